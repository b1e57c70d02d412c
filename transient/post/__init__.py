"""After a run: the analysis of a trajectory file (`analysis`, for `transient inspect`) and the figures (`plots`).

May import: `io`, `physics`, and (for the steady figures) `models.steady`. Imported by `cli` and `studies`."""
