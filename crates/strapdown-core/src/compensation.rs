//! Blocks 1 and 2: the kinematic-algorithmic recovery of ω, ω̇ and W from the deflection angles
//! (spec section 4). Filled in by the sensor-block issue.
