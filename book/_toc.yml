format: jb-book
root: intro
parts:
  - caption: The reproduction
    chapters:
      - file: lot
      - file: planning
      - file: robot
      - file: table1
      - file: figures
      - file: beyond
      - file: robustness
      - file: other_lots
      - file: carlike
      - file: performance
      - file: notes
  - caption: The executed notebooks
    chapters:
      - glob: notebooks/*
  - caption: Reference
    chapters:
      - file: api
      - file: glossary
      - file: own_experiment
