"""Pure numpy outer loop: references and position controllers (one file per controller)."""
