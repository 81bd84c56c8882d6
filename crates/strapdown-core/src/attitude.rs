//! Block 3: attitude from the body rate (spec section 5). Filled in by the navigation-computer issue.
