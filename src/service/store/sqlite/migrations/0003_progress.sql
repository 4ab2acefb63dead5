-- Version 3: the progress (0..1) a job had reached when it was cancelled.
ALTER TABLE jobs ADD COLUMN progress REAL;
