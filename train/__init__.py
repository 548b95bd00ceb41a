"""train stage of tunnelvib (see DESIGN.md §1)."""
