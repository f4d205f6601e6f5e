"""Drive subpackage."""
