/* Tables as cards on a phone (layout: hbrake.css, "@media screen and (max-width: 40rem)").

   Every table of the article gets, on each body cell, a data-label naming its column (the
   header rows' texts above it), which the phone layout prints before the cell. A table with
   prose in it (a cell of more than PROSE characters: the intro's claims table, the robustness
   chapter's verdicts) is also marked "hb-cards": on a phone each of its rows is then one
   block, the row's heading first and every cell below it with its label. Other tables keep
   their grid and scroll sideways inside their own box. A table whose body has row spans
   (pandas' grouped indexes) is left as a grid: its cells do not line up with one column. */
(function () {
  "use strict";
  const PROSE = 50;

  function headerLabels(table) {
    const labels = [];
    if (!table.tHead) return labels;
    for (const row of table.tHead.rows) {
      let col = 0;
      for (const cell of row.cells) {
        const text = cell.textContent.trim();
        for (let k = 0; k < cell.colSpan; k += 1, col += 1) {
          if (text) labels[col] = labels[col] ? labels[col] + " " + text : text;
        }
      }
    }
    return labels;
  }

  function label(table) {
    const labels = headerLabels(table);
    const body = Array.from(table.tBodies);
    if (!labels.length || body.some((b) => b.querySelector("[rowspan]"))) return;
    let prose = false;
    for (const tbody of body) {
      for (const row of tbody.rows) {
        let col = 0;
        for (const cell of row.cells) {
          if (labels[col] && cell.tagName === "TD") cell.dataset.label = labels[col];
          prose = prose || cell.textContent.trim().length > PROSE;
          col += cell.colSpan;
        }
      }
    }
    if (prose) table.classList.add("hb-cards");
  }

  function run() {
    document.querySelectorAll("article table").forEach(label);
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", run);
  } else {
    run();
  }
})();
