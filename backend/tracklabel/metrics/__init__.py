"""Pure metric and statistics computations: numpy in, numbers out.

Nothing here may import the web framework, the database layer or the file system helpers of
``tracklabel.evaluation``; the evaluation and the DB-backed services call into these modules.
"""
