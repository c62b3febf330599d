from __future__ import annotations

from fastapi import APIRouter, Request, status

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import WorkerIn, WorkerOut
from tracklabel.auth import repository, service
from tracklabel.auth.models import Role, User

router = APIRouter(prefix="/api/workers", tags=["workers"], route_class=TransactionalRoute)


def _out(request: Request, secret: str, worker: User) -> WorkerOut:
    token = service.worker_link_token(secret, worker)
    return WorkerOut(
        id=worker.id, display_name=worker.display_name, link=f"{request.base_url}w/{token}"
    )


@router.post("", status_code=status.HTTP_201_CREATED)
def create_worker(
    body: WorkerIn, request: Request, _admin: AdminUser, session: SessionDep, settings: SettingsDep
) -> WorkerOut:
    worker = service.create_worker(session, display_name=body.display_name, external_id=None)
    return _out(request, settings.secret_key, worker)


@router.get("")
def list_workers(
    request: Request, _admin: AdminUser, session: SessionDep, settings: SettingsDep
) -> list[WorkerOut]:
    workers = repository.list_users(session, Role.worker)
    return [_out(request, settings.secret_key, w) for w in workers]
