# The servo law per tick: VisualServo against ViSP's bare vpServo law on the same features.
vbc_add_benchmark(control LIBS vbc::control)
