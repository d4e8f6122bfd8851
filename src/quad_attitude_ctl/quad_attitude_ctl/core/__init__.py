"""Pure numpy inner loop: attitude controllers (one file each) and transmission triggers."""
