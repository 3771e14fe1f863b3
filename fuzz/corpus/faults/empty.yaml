faults: {}
