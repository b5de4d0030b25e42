title: "Gear rattle in manual transmissions: a reproduction of Zhao (2002)"
author: The rattle project
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [".*", "**/.*", _build, "**/.ipynb_checkpoints", tests, rattle, tools, benchmarks, README.md,
                   "book/_static", "notebooks/results", "results"]
execute:
  # tools/book.py executes every notebook with papermill first and builds with this switched off;
  # a plain `jupyter-book build .` executes them here.
  execute_notebooks: force
  timeout: 1800
  allow_errors: false
  raise_on_error: true
  show_tb: true
  stderr_output: warn
parse:
  myst_enable_extensions: [dollarmath, amsmath, colon_fence, deflist]
html:
  use_repository_button: false
  use_issues_button: false
  home_page_in_navbar: true
sphinx:
  config:
    html_show_copyright: false
    html_static_path: ["book/_static"]
    mathjax_path: "vendor/mathjax/tex-mml-chtml.js"
    nb_ipywidgets_js:  # order matters: require.js, the setup shim, then the widget manager
      "vendor/require.js": {}
      "vendor/html-manager/embed-setup.js": {}
      "vendor/html-manager/embed-amd.js":
        "data-jupyter-widgets-cdn": "https://cdn.jsdelivr.net/npm/"
