"""Build, regression and browser tooling for the book (not part of the rattle package)."""
