"""Many-case studies: a base case and what varies (spec), run as Dask tasks (execute), their
metrics in one table (table) and the plots that compare them (plots)."""
