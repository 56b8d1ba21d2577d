# Table of contents (https://jupyterbook.org/en/stable/structure/toc.html)
#
# Numbering: the chapters of the numbered part are numbered 1, 2, 3, ... in the
# order listed (the root page is not numbered), and figures per chapter, so
# "Figure 3.1" is the first figure of the third entry. Keep thesis chapter N as
# the N-th chapter entry. To split a chapter over several files, list the extra
# files under `sections:` of its entry (they become sections N.k and their
# figures continue N.k); never as chapter entries of their own.
format: jb-book
root: book/index
parts:
- caption: Thesis
  numbered: true
  chapters:
  - file: book/intro
  - file: book/ch2_preliminaries
  - file: book/ch3_polar
  - file: book/ch4_time_varying
  - file: book/ch5_ros
  - file: book/ch6_conclusions
# Beyond the thesis: a separate numbered part after the thesis chapters; with
# use_multitoc_numbering its chapters continue the count (7, 8), so the thesis'
# chapter and figure numbers do not change.
- caption: Beyond the thesis
  numbered: true
  chapters:
  - file: book/beyond_limits
  - file: book/beyond_ros_tv
- caption: Verification and back matter
  chapters:
  - file: book/appendix_verification
  - file: book/appendix_claims
  - file: book/appendix_montecarlo
  - file: book/errata
  - file: book/appendix_benchmarks
  - file: book/own_law
  - file: book/api
  - file: book/bibliography
  - file: book/cite
