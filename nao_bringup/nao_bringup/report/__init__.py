"""Mission reports from recorded data (no rclpy): time series out of a bag
(:mod:`~nao_bringup.report.bag_tracks`), walk numbers (:mod:`~nao_bringup.report.walk_analysis`)
and plots (:mod:`~nao_bringup.report.plots`). Everything below the bag reader works on numpy
arrays, so it can be fed synthetic data."""
