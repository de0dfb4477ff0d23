# hil/: plant nodes, scenario runner, fault injection, recording (fuzzyrl::hil).
# Grows with issue 8.
