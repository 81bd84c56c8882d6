//! Forward physics of the gyro and accelerometer triads (spec sections 2, 3 and 9). Filled in by
//! the sensor-block issue.
