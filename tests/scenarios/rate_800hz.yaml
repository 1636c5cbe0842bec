# The paper's control rate (800 Hz, DRACO3's servo_dt 0.00125 s).
control: {rate_hz: 800}
