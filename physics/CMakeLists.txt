# physics: filled in by its issue
