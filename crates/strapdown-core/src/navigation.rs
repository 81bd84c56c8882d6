//! Block 4: acceleration, velocity and position in the launch-centred inertial frame (spec
//! section 6). Filled in by the navigation-computer issue.
