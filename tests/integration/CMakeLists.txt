# Integration tests (image -> table -> fit, scene -> table -> fit) are added by the
# imaging and simulation modules as they land.
