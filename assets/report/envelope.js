// The envelope page: hover a heat-map cell to read it, click it to move
// the 3-D fin with that cell's gait.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("raygait-data").textContent);
  const player = window.RaygaitFin.create(document.getElementById("fin3d"), data.scene);
  window.RaygaitFin.controls(player);
  const byK = new Map(data.cells.map((c) => [c.k, c]));
  const hover = document.getElementById("hover");
  const f = (v, d) => (v === null || v === undefined ? "-" : v.toFixed(d));
  function describe(c) {
    const head = `${data.x_name} ${f(c.x, 3)}, ${data.y_name} ${f(c.y, 3)}: `;
    if (c.theta_max_deg === null) return head + `no feasible flap (${c.status})`;
    return head + `largest feasible theta_max ${f(c.theta_max_deg, 3)} deg, tip amplitude ` +
      `${f(c.amplitude_mm, 1)} mm peak to peak, binding region ${c.binding_region || "none"}`;
  }
  const cells = document.querySelectorAll("#heatmap rect.cell");
  function choose(rect) {
    const c = byK.get(Number(rect.dataset.k));
    if (!c || !c.gait) return;
    cells.forEach((r) => r.classList.remove("chosen"));
    rect.classList.add("chosen");
    player.setGait(c.gait);
  }
  cells.forEach((rect) => {
    rect.addEventListener("mouseenter", () => {
      hover.textContent = describe(byK.get(Number(rect.dataset.k)));
    });
    rect.addEventListener("click", () => choose(rect));
  });
  document.getElementById("env-bar").style.background = document.getElementById("cb-bar").style.background;
  const first = document.querySelector(`#heatmap rect.cell[data-k="${data.first}"]`);
  if (first) choose(first);
  else player.setGait({ theta_max_deg: 0, nc: 0, ns: 0, delta_deg: 0, phase: 0, label: "no feasible cell: the fin at rest" });
  player.play();
  window.raygaitReport = { player, data };
})();
