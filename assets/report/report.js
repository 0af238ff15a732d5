// The report page: the 3-D fin of its one gait, playing from the start.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("raygait-data").textContent);
  const player = window.RaygaitFin.create(document.getElementById("fin3d"), data.scene);
  window.RaygaitFin.controls(player);
  player.setGait(data.gait);
  player.play();
  window.raygaitReport = { player, data };
})();
