format: jb-book
root: book/intro
parts:
  - caption: Reading and running the book
    chapters:
      - file: book/conventions
      - file: book/parameters
  - caption: "Chapter 2: modelling the powertrain"
    chapters:
      - file: notebooks/ch2_excitation_and_clutch
      - file: notebooks/ch2_powertrain_model
      - file: notebooks/ch2_decoupling
  - caption: "Chapter 3: numerical algorithms"
    chapters:
      - file: notebooks/ch3_fet
  - caption: "Chapter 4: the NT350 transmission"
    chapters:
      - file: notebooks/ch4_nt350
  - caption: "Chapter 5: parametric studies"
    chapters:
      - file: notebooks/ch5_parametric
  - caption: Beyond the thesis
    chapters:
      - file: notebooks/rattle_maps
      - file: notebooks/periodic_rattle
  - caption: Reproduction
    chapters:
      - file: book/ledger
      - file: book/references
  - caption: The package
    chapters:
      - file: book/api
