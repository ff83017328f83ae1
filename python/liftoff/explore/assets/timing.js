// liftoff explore: how long the browser took from a map update's request to the redrawn map.
// Dash calls requestPre/requestPost around every callback request (the app's renderer hooks);
// only the map's own update (its first output is map.figure) starts the clock, and the first
// plotly_afterplot on the map after its answer arrived stops it. The result goes to #draw-ms,
// which no callback writes.
window.liftoffExplore = (function () {
  var started = null;
  var answered = false;
  var attached = null;
  function isMapUpdate(payload) {
    return !!payload && typeof payload.output === 'string' && payload.output.indexOf('..map.figure...') === 0;
  }
  function attach() {
    var gd = document.querySelector('#map .js-plotly-plot');
    if (!gd || gd === attached || typeof gd.on !== 'function') { return; }
    attached = gd;
    gd.on('plotly_afterplot', function () {
      if (started === null || !answered) { return; }
      var ms = performance.now() - started;
      started = null;
      var out = document.getElementById('draw-ms');
      if (out) { out.textContent = ms.toFixed(0); out.dataset.ms = ms.toFixed(1); }
    });
  }
  // The map's plot appears once Plotly has loaded, after the first requests have gone out.
  var poll = setInterval(function () { attach(); if (attached) { clearInterval(poll); } }, 50);
  return {
    requestPre: function (payload) {
      // Only a redraw counts: the first map's time would include loading Plotly itself.
      if (isMapUpdate(payload) && attached) { started = performance.now(); answered = false; }
    },
    requestPost: function (payload, response) {
      if (!isMapUpdate(payload)) { return; }
      answered = true;
      // A rejected value leaves the map as it was: nothing will be drawn, so stop waiting.
      if (!(response && response.map)) { started = null; }
    }
  };
})();
