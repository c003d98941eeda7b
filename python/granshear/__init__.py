"""granshear: Python side of the sheared-granular-flow simulator (readers and plots)."""
