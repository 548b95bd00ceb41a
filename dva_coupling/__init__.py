"""dva_coupling stage of tunnelvib (see docs/design.md §1)."""
