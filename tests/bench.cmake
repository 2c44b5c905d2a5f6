# stepmap-bench end to end: JSON/CSV fields, --deform, bad input (never timings).
stepmap_add_pytest(bench_cli FILE tests/bench_test.py ARGS --bench $<TARGET_FILE:stepmap-bench> LABELS gpu cli TIMEOUT 600)
