# Jupyter Book 1.x (Sphinx). Built offline by `make book`: no CDN, no
# intersphinx; MathJax is served from the site itself (tools/prepare_book.py
# copies it to _extra, which Sphinx copies to the site root).
title: "Self-parking with A*: a reproduction"
author: The parking reproduction contributors
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, Thumbs.db, .DS_Store, "**.ipynb_checkpoints", "generated/**"]

execute:
  # The experiments notebooks are run by papermill (make experiments); the
  # book only shows what they saved.
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - colon_fence
    - dollarmath
    - amsmath
    - substitution

bibtex_bibfiles:
  - references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true
  use_multitoc_numbering: true

launch_buttons:
  thebe: false
  binderhub_url: ""
  colab_url: ""

repository:
  url: ""

sphinx:
  # The API reference (api.md) from the package's docstrings.
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.autosummary
  local_extensions:
    strip_thebe: _ext
    bibstyle: _ext
    apiref: _ext
    codesize: _ext
    papernumbers: _ext
    findings: _ext
    downloads: _ext
    # Version, commit and date in every page's footer (the theme's extra_footer), from the checkout.
    provenance: _ext
  config:
    intersphinx_mapping: {}
    # Links to a section of another page ([text](table1.md#the-papers-claims)), as the findings on the
    # first page make: an anchor that does not exist fails the build.
    myst_heading_anchors: 3
    # Relative to _static, hence the '..': the file is at the site root.
    mathjax_path: ../mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full
    html_extra_path: [_extra]
    # MathJax 2 is configured through MathJax.Hub.Config; stop MyST from
    # writing a MathJax 3 configuration over it.
    myst_update_mathjax: false
    mathjax3_config: null
    mathjax2_config:
      # The pinned MathJax ships only the STIX-Web fonts: without this it asks
      # for the TeX fonts, which are not there, and leaves equations unset.
      "HTML-CSS":
        availableFonts: []
        preferredFont: null
        webFont: STIX-Web
        imageFont: null
        # MathJax measures fonts against a blank face loaded from about:blank,
        # which the browser refuses (a CORS error on every page with
        # equations); a local() face that does not exist fails silently.
        styles:
          "@font-face":
            font-family: MathJax_Blank
            src: "local('MathJax_Blank')"
      SVG:
        font: STIX-Web
      tex2jax:
        inlineMath: [["\\(", "\\)"]]
        displayMath: [["\\[", "\\]"]]
        processClass: "math|tex2jax_process|mathjax_process"
        ignoreClass: "tex2jax_ignore|mathjax_ignore"
    bibtex_reference_style: author_year
    # book/_ext/bibstyle.py: the bibliography labelled "Çelebi et al. 2021", like the citations.
    bibtex_default_style: authoryear
    # Per chapter (numbered in _toc.yml); our reproductions of the paper's Table 1 and
    # Figures 4-5 carry the paper's names instead (book/_ext/papernumbers.py).
    numfig: true
    numfig_secnum_depth: 1
    autodoc_member_order: bysource
    # The page's contents list its modules, not every function and attribute.
    toc_object_entries: false
    autodoc_default_options:
      undoc-members: false
    autosummary_generate: false
    # Types of other libraries have no documentation in this offline book to link to.
    nitpick_ignore_regex:
      - [py:class, "(numpy|np|pandas|pd|pymunk|matplotlib|plt|shapely|networkx|dask|distributed|nbformat|PIL|numba|scipy)(\\..*)?"]
      - [py:class, "(ndarray|NDArray|DataFrame|Series|Figure|Axes|ArrayLike)"]
      - [py:class, "(pathlib|os|collections|typing|concurrent|subprocess|numbers|types|ast)\\..*"]
      # The lot file's pydantic schema classes are documented as the schema (data/scenes/lot.schema.json).
      - [py:class, "parking\\.lot\\.schema\\.\\w+File"]
      - [py:func, "platform\\..*"]
      # Private helpers, and module constants without a docstring, are not documented.
      - [py:.*, "(.*\\.)?_\\w+"]
      - [py:data, "(parking\\.)?(\\w+\\.)*[A-Z][A-Z0-9_]+"]
      - [py:attr, "SimConfig\\.\\w+"]
      - [py:func, "parameter_table"]
    html_static_path: [_static]
    html_css_files: [publish.css]
    html_favicon: _static/favicon.svg
    # The page's own contents go to the left column, above the book's: the
    # right column is left free so that figures and tables can be shown at a
    # legible size (tools/check_book_browser.py checks it).
    html_sidebars:
      "**": [navbar-logo.html, search-button-field.html, page-toc.html, sbt-sidebar-nav.html]
    # No stored mode on a first visit: start light instead of logging
    # "Got invalid theme mode" in the console.
    html_context:
      default_mode: light
    html_theme_options:
      secondary_sidebar_items: []
      use_download_button: false
      use_fullscreen_button: false
      search_bar_text: "Search this book..."
