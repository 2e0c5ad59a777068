"""Analysis: what reads runs (bags, recorded states) and computes from them."""
