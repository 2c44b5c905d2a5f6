# Hostile glTF and scene files, and outputs that are all or nothing (issue 31): tests/hostile_test.py
# makes the files at test time (tests/hostile_files.py) in a temporary folder.
stepmap_add_pytest(hostile_files FILE tests/hostile_test.py ARGS --render $<TARGET_FILE:stepmap-render>
                   LABELS gpu cli quick TIMEOUT 300)
