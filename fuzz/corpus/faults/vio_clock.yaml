faults: {vio: {resets: [15.0, 30]}, clock: {jitter_ms: 2.0}}
