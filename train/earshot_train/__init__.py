"""Training and export of earshot's localization networks (docs/TRAINING.md)."""
