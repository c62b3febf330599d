import { QueryClientProvider } from "@tanstack/react-query";
import { StrictMode } from "react";
import { createRoot } from "react-dom/client";
import { RouterProvider } from "react-router";
import { setCsrfToken } from "./api/client";
import { createQueryClient } from "./api/queryClient";
import { createAppRouter, loginPathFor } from "./router";
import "./styles.css";

const router = createAppRouter();

const queryClient = createQueryClient(() => {
  setCsrfToken(null);
  queryClient.clear();
  const { pathname, search } = window.location;
  if (pathname !== "/login") void router.navigate(loginPathFor(pathname + search), { replace: true });
});

const root = document.getElementById("root");
if (!root) throw new Error("#root is missing from index.html");

createRoot(root).render(
  <StrictMode>
    <QueryClientProvider client={queryClient}>
      <RouterProvider router={router} />
    </QueryClientProvider>
  </StrictMode>,
);
