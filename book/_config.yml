# Jupyter Book 1.x configuration for the ndclab course site. Builds fully offline.
title: "ndclab: feedback control on a virtual torsional rig"
author: ndclab developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, "**.ipynb_checkpoints", README.md]

execute:
  execute_notebooks: "off"      # built from the stored, nbval-verified outputs (make book EXECUTE=1 re-executes)
  timeout: 300
  allow_errors: false
  run_in_temp: false

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - deflist
    - substitution

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: true
  use_fullscreen_button: false
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  local_extensions:
    docstring_bars: _ext
    lab_equations: _ext   # (2.3) in Lab 02; other pages restart at (1)
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    - sphinx_exercise
    - sphinx_togglebutton
    - sphinx-mathjax-offline   # the package installs under this hyphenated name
  config:
    nb_ipywidgets_js: {}
    math_numfig: false     # per-page equation numbers (numfig's run across the book); see _ext/lab_equations.py
    html_show_copyright: true
    html_context:
      default_mode: auto   # pydata theme logs a console error without it
    html_theme_options:
      search_bar_text: "Search the course..."
      use_download_button: true
    suppress_warnings: ["mystnb.unknown_mime_type"]
    autodoc_typehints: none
    autodoc_member_order: bysource
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
    nitpick_ignore_regex:
      - ["py:(class|data|obj|attr|exc)", ".*"]
