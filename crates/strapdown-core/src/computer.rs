//! The streaming `NavigationComputer` that chains blocks 1 to 7 (spec sections 4 to 8). Filled in
//! by the navigation-computer issue.
