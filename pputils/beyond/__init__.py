"""Beyond the thesis: a differential-drive robot model with real limits (``robot``), sweeps of it on a
Dask cluster (``sweep``) and the stored limit studies of the book (``limit_studies``)."""
