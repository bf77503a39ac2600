//! Ascension Flock of Birds driver (filled in by its own issue).
