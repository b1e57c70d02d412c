"""Studies built on runs: the standard cases they share (`cases`), the work-precision benchmark (`bench`) and
the stability map (`stability`).

May import every other stage. Imported by `cli` only."""
