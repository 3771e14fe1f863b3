estimator: {window_size: 8}
