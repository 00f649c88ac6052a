"""Sensor error models (magnetometer, gyro, attitude determination, orbit knowledge) and the sensors node."""
