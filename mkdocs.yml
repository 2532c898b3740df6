# The manual as a site: mkdocs build --strict (CI), mkdocs serve (to read it locally).
# Install: pip install -c constraints.txt -e ".[docs]"
site_name: DP-HIL bench
site_description: Hardware-in-the-loop test bench for dynamic positioning systems
docs_dir: docs
theme:
  name: readthedocs
  navigation_depth: 3
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
# Strict mode fails on every warning; these make a page left out of the nav, a link to a
# missing page and an anchor that no heading makes warnings.
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Using the bench:
      - Runs, reports and verdicts: runs.md
      - Scenarios: scenarios.md
      - Command line: cli.md
  - Users:
      - FAT with a real AC500: fat.md
      - Hardware in the loop: hil.md
      - Run in Docker: docker.md
      - Station-keeping capability: capability.md
      - In CI: ci.md
      - Regression of a software change: regress.md
      - FMUs for the Open Simulation Platform: fmu.md
  - The regulator:
      - The regulator in ST: regulator.md
      - The soft-PLC: softplc.md
  - For developers:
      - The vessel model: vessel-model.md
      - Architecture: architecture.md
      - The run folder: run-folder.md
      - Benchmarks: benchmarks.md
