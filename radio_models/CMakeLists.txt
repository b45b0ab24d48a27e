# radio_models: filled in by its issue
