from __future__ import annotations

from fastapi import APIRouter, Request, Response, status

from tracklabel.api.deps import SESSION_COOKIE, AuthDep, SessionDep, SettingsDep, client_address
from tracklabel.api.observe import note_user
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import LoginIn, SessionOut, UserOut, WorkerLinkIn
from tracklabel.auth import service
from tracklabel.auth.service import IssuedSession
from tracklabel.settings import Settings

router = APIRouter(prefix="/api/auth", tags=["auth"], route_class=TransactionalRoute)


def set_session_cookie(
    request: Request, response: Response, settings: Settings, issued: IssuedSession
) -> SessionOut:
    note_user(request.scope, issued.user.id)
    response.set_cookie(
        SESSION_COOKIE,
        issued.token,
        max_age=settings.session_days * 86400,
        httponly=True,
        samesite="lax",
        secure=settings.secure_cookies,
        path="/",
    )
    return SessionOut(user=UserOut.model_validate(issued.user), csrf_token=issued.csrf_token)


@router.post("/login")
def login(
    body: LoginIn,
    request: Request,
    response: Response,
    session: SessionDep,
    settings: SettingsDep,
) -> SessionOut:
    user = service.sign_in(
        session, settings.login_policy, body.username, body.password, client_address(request)
    )
    return set_session_cookie(
        request, response, settings, service.start_session(session, user, settings.session_days)
    )


@router.post("/worker-link")
def worker_link(
    body: WorkerLinkIn,
    request: Request,
    response: Response,
    session: SessionDep,
    settings: SettingsDep,
) -> SessionOut:
    user = service.worker_from_link(session, settings.secret_key, body.token)
    return set_session_cookie(
        request, response, settings, service.start_session(session, user, settings.session_days)
    )


@router.get("/me")
def me(auth: AuthDep) -> SessionOut:
    user, csrf_token = auth
    return SessionOut(user=UserOut.model_validate(user), csrf_token=csrf_token)


@router.post("/logout", status_code=status.HTTP_204_NO_CONTENT)
def logout(request: Request, response: Response, auth: AuthDep, session: SessionDep) -> None:
    service.end_session(session, request.cookies[SESSION_COOKIE])
    response.delete_cookie(SESSION_COOKIE, path="/")
