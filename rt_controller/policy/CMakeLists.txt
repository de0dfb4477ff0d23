# fuzzyrl::policy: fuzzy policy description, validation, compiled evaluation, files.
