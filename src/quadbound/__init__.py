"""quadbound."""
