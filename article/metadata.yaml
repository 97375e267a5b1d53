# The article's metadata, in the keys of ReScience C's metadata.yaml (the journal's template is not
# available offline; tools/make_article.py renders this block on the first page). Values that are
# results ({{ ... }}) are filled in from data/results when the article is built.
title: "[Re] Autonomous self-parking robot using A-star in VREP"
authors:
  - name: The parking reproduction contributors
    affiliation: Independent replication; code, data and this article in one repository
type: Replication
domain: Robotics, path planning
language: Python
keywords: [self-parking, A*, path smoothing, differential-drive robot, replication]
code:
  url: This repository (git); the commit is printed on the first page when the article is built
  contents: "package parking/, notebooks experiments/, pipeline workflow/, book book/, this article article/"
data:
  results: "data/results/: table1.csv, scenarios.csv, figure4.csv, figure5.csv, lot_summary.json"
  rebuilt_by: make reproduce (results), make article (this article)
# {{ licence }}: CITATION.cff's licences, in the words of the book's footer (book/_ext/provenance.py).
licence: "{{ licence }} The paper's text is not reproduced."
contributors:
  editor: not yet assigned
  reviewers: not yet assigned
dates:
  received: not yet submitted
  published: not yet published
replication:
  cite: >-
    U. Çelebi, M. U. Khan, M. A. Demirhan, M. H. Gol Mohammadzadeh. "Autonomous self-parking robot
    using A-star in VREP". Veri Bilimi Dergisi (2021).
  url: www.dergipark.gov.tr/veri
  doi: none printed in the paper (nor volume or pages)
  type: >-
    Partial replication, successful in part: of the paper's {{ v.n_claims }} claims about its Table 1,
    {{ v.n_claims_holds }} hold ({{ v.n_claims_by_construction }} by construction) and {{ v.n_claims_holds_in_part }} hold in part;
    its magnitudes, its lot and Figures 4 and 5 could not be compared
