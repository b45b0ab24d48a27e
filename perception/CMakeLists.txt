# perception: filled in by its issue
