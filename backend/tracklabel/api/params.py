"""The types of what a request carries at the edge: ids, counts, coordinates and link tokens.

Every integer that reaches the database is checked against the column's range here, before a
query runs: Postgres ``integer`` holds -2**31 .. 2**31-1 and answers a larger bind parameter
with an error (a 500, were it not stopped), SQLite overflows at 2**63. Every signed token is
checked against its alphabet (URL-safe base64 and ``.``) before any HMAC runs. Out of range or
off-alphabet is a 422 naming the field, never a 500. Use these aliases for every path
parameter, query parameter and body field of these kinds (COORDINATION.md, "conventions");
tests/api/test_edge_types.py fails for an integer in the OpenAPI schema without bounds.
"""

from __future__ import annotations

from typing import Annotated

from annotated_types import Ge, Le
from pydantic import Field, StringConstraints

INT4_MAX = 2**31 - 1

# A row id (primary or foreign key): 1 .. INT4_MAX.
Id = Annotated[int, Ge(1), Le(INT4_MAX)]
# A frame index, count or other non-negative integer stored in an ``integer`` column.
Count = Annotated[int, Ge(0), Le(INT4_MAX)]
FrameIndex = Count
# A random seed (kept in the sampling run's report): 31 bits are plenty, and one bound for
# every integer keeps the rule simple.
Seed = Count
# A coordinate or other real number: JSON NaN / Infinity (which Python's parser accepts) is
# refused here rather than deep in a service.
Finite = Annotated[float, Field(allow_inf_nan=False)]

TOKEN_PATTERN = r"^[A-Za-z0-9_\-]{1,1024}(\.[A-Za-z0-9_\-]{1,256})?$"
# A signed link token (campaign link, personal worker link): URL-safe base64 payload "." MAC.
LinkToken = Annotated[str, StringConstraints(pattern=TOKEN_PATTERN, max_length=1281)]
