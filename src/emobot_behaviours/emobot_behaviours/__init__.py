"""The EMOBOT bank of behaviour primitives with switching and mixing controllers."""
