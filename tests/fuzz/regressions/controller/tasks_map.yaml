solver: {pinv_threshold: 0.0001, pinv_lambda: 0.0001, eta: 1.0}
tasks: {a: 1}
