# The CI soaks (issue 28): a few hundred live changes in one headless stepmap-viewer run and in the
# window under Xvfb (skipped without xvfb-run), nothing growing (tests/soak_test.py,
# tools/soak/soak.py). Label soak, not quick: about 3.5 minutes here.
if(TARGET stepmap-viewer)
  stepmap_add_pytest(soak FILE tests/soak_test.py ARGS --viewer $<TARGET_FILE:stepmap-viewer> -s
                     LABELS gpu viewer soak TIMEOUT 600)
endif()
