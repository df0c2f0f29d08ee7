site_name: hoistdyn
site_description: Structural dynamics of overhead cranes lifting a load off the ground
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - Use: use.md
  - Case file: case-file.md
  - Results: results.md
  - Model: model.md
  - Independent checks: checks.md
  - Comparison with the paper: paper.md
  - Design studies: design.md
  - Fatigue: fatigue.md
  - Calibration: calibration.md
  - Input checks: robustness.md
  - Speed: speed.md
  - Layout: layout.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
