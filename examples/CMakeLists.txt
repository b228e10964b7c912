# Examples built against the library targets.
