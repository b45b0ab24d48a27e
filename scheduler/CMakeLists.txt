# scheduler: filled in by its issue
