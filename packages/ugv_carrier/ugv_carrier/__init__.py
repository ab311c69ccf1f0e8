"""The UGV carrier: differential drive, wheel odometry, reel mount and pose composition."""
