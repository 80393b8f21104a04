"""`lsopa evaluate`: the paper's error test by gap filling on real takes (its section 4)."""
