import { NavLink } from "react-router";

/** The gold pages' own navigation: the gold videos and the refiners' screenings. */
export function GoldNav() {
  return (
    <nav className="sub-nav" aria-label="Gold">
      <NavLink to="/gold" end>
        Gold videos
      </NavLink>
      <NavLink to="/gold/screenings">Screenings</NavLink>
    </nav>
  );
}
