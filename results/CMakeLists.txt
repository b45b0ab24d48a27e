# results: filled in by its issue
