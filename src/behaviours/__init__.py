"""Side-effect-free robot behaviours (avoid, follow, guard) driven by lidar scans."""
