"""PyBullet simulation of a UGV with a tether reel and a tethered quadrotor."""
