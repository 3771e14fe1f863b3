faults: {tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}}
