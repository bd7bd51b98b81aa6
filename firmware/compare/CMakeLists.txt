# firmware/compare/: the estimator and control-law comparison matrix (ema-compare).
