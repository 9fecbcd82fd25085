"""The parts of the soft core (:mod:`foveacl.scheduler`): its fovea memory, the step and batched
issue loop with its unit queues, hazards and interrupts, the fused interpreter's build and run, and
the report of a run."""
