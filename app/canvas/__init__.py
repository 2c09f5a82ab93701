"""The drawing canvas: the arm, each run's reference and trace, the law's terms, and the thinning of long paths."""
