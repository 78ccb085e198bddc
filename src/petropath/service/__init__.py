"""The planning service and browser console (``petropath serve``): FastAPI on uvicorn.

Nothing in the library imports this package; it calls the library through its public functions
and answers the records of the results' own ``to_record()``.
"""

from __future__ import annotations

from petropath.service.app import create_app
from petropath.service.config import ServiceConfig

__all__ = ["create_app", "ServiceConfig"]
