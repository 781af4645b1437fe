site_name: neurofield
site_description: Oscillatory neural fields for globally optimal path planning (Lemmon, NIPS 1991)
repo_name: neurofield
# Built offline in strict mode (tests/test_docs_site.py): any warning, broken link or
# unresolved reference fails the build.
strict: true
docs_dir: docs
site_dir: site
exclude_docs: |
  hooks/
  report.html

theme:
  name: material
  font: false  # no web fonts from a CDN: the system's fonts
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default

plugins:
  - search
  - offline  # the built site/ works from the file system (file://), no server needed
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]  # core/, server/ and experiments/ sit at the top (hooks/griffe_namespace.py)
          options:
            docstring_style: numpy
            extensions:
              - docs/hooks/griffe_namespace.py:Namespace
              - docs/hooks/griffe_namespace.py:DoctestBlocks
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: false
            filters: ["!^_"]

extra:
  # material's offline plugin would load this shim from a CDN; the site carries its own copy
  polyfills:
    - assets/vendor/iframe-worker-shim.js

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - User guide:
      - Python API: python.md
      - 3-D worlds and tori: nd.md
      - Costmaps, goals, many robots: costmaps.md
      - "Fleets (MAPF)": mapf.md
      - Car-like robots: car.md
      - Living maps: living.md
      - A planar arm: arm.md
      - Maps and the command line: maps.md
      - The page: page.md
      - "Compare: the field beside A*": compare.md
      - The 3-D scene: scene.md
      - The demo without an install: demo.md
  - REST and websocket: rest.md
  - Design and contracts: design.md
  - The paper:
      - Reproducing the paper: reproduce.md
      - The reproduction report: report.md
      - "Note: inhibition in N dimensions": inhibition_nd.md
      - "Note: costs as conduction delays": cost_field.md
  - Benchmarks: benchmarks.md
  - API reference:
      - neurofield.core: reference/core.md
      - neurofield.core.cspace: reference/cspace.md
      - neurofield.core.mapf: reference/mapf.md
      - neurofield.core.vehicle: reference/vehicle.md
      - neurofield.core.maps: reference/maps.md
      - neurofield.server: reference/server.md
