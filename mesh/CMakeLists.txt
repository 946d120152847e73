# mesh: filled in by its issue
