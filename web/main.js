// main.js - loads the model (parts, settings, joint angles) and the views, then wires the two
// sections. Without them nothing can be labelled, so a failure here is shown at the top.

import { ApiError, getJSON } from "./api.js";
import { setupEstimate } from "./estimate.js";
import { setupExplore } from "./explore.js";

async function start() {
  const pageError = document.getElementById("page-error");
  try {
    const [model, v] = await Promise.all([getJSON("/model"), getJSON("/views")]);
    const views = v.views || [];
    const setPose = setupExplore(model, views);
    setupEstimate(model, views, setPose);
    document.body.dataset.ready = "true";
  } catch (err) {
    pageError.hidden = false;
    pageError.textContent = `The page could not start: ${err instanceof ApiError ? err.readable : err.message}`;
  }
}

start();
