"""dva_coupling stage of tunnelvib (see DESIGN.md §1)."""
