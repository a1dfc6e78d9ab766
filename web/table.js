// table.js - the pose table: view direction, roll, and each finger's setting with its joint
// angles, read from GET /model (so the best answer and every candidate are shown the same way).

import { FINGERS } from "./api.js";

function fmt(x, digits = 3) {
  return Number.isInteger(x) ? String(x) : x.toFixed(digits).replace(/\.?0+$/, "");
}

export function directionText(d) {
  return d ? `(${d.map((v) => fmt(v)).join(", ")})` : "unknown";
}

function cell(tag, text, cls) {
  const c = document.createElement(tag);
  if (cls) c.className = cls;
  c.textContent = text;
  return c;
}

// Fills tbody with the rows of `pose` ({view, roll, direction?, thumb, ...}); `views` (from
// GET /views) supplies the direction when the pose carries none.
export function fillPoseTable(tbody, pose, model, views) {
  const rows = [];
  const dir = pose.direction || (views && views[pose.view] && views[pose.view].direction);
  const view = document.createElement("tr");
  view.dataset.part = "view";
  view.append(cell("th", "View"), cell("td", `#${pose.view}`, "setting"),
              cell("td", `direction ${directionText(dir)}`, "joints"));
  view.firstChild.scope = "row";
  rows.push(view);
  const roll = document.createElement("tr");
  roll.dataset.part = "roll";
  roll.append(cell("th", "Roll"), cell("td", `${fmt(pose.roll ?? 0, 2)}°`, "setting"),
              cell("td", "about the view direction", "joints"));
  roll.firstChild.scope = "row";
  rows.push(roll);
  for (const f of FINGERS) {
    const part = model.parts.find((p) => p.name === f);
    const s = part && part.settings[pose[f]];
    const tr = document.createElement("tr");
    tr.dataset.part = f;
    const th = cell("th", f);
    th.scope = "row";
    const joints = cell("td", "", "joints");
    if (s) {
      for (const [j, deg] of Object.entries(s.joints_deg)) {
        const span = cell("span", `${j} ${fmt(deg, 1)}°`, "joint");
        span.dataset.joint = j;
        span.dataset.deg = String(deg);
        joints.append(span, " ");
      }
    }
    tr.append(th, cell("td", s ? s.name : `setting ${pose[f]}`, "setting"), joints);
    rows.push(tr);
  }
  tbody.replaceChildren(...rows);
}

// "thumb tucked, index spread, ..." for a status line.
export function settingsText(pose, model) {
  return FINGERS.map((f) => {
    const part = model.parts.find((p) => p.name === f);
    const s = part && part.settings[pose[f]];
    return `${f} ${s ? s.name : pose[f]}`;
  }).join(", ");
}
