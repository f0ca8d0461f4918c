"""The EMOBOT internal value system: drives and emotions."""
