// liftoff explore: how long the browser took from a map update's request to the redrawn map.
// Dash calls requestPre/requestPost around every callback request (the app's renderer hooks);
// only the map's own update (its first output is map.figure) starts the clock, and Plotly's
// plotly_afterplot on the map stops it. The result goes to #draw-ms, which no callback writes.
window.liftoffExplore = (function () {
  var started = null;
  var attached = null;
  function isMapUpdate(payload) {
    return !!payload && typeof payload.output === 'string' && payload.output.indexOf('..map.figure...') === 0;
  }
  function attach() {
    var gd = document.querySelector('#map .js-plotly-plot');
    if (!gd || gd === attached || typeof gd.on !== 'function') { return; }
    attached = gd;
    gd.on('plotly_afterplot', function () {
      if (started === null) { return; }
      var ms = performance.now() - started;
      started = null;
      var out = document.getElementById('draw-ms');
      if (out) { out.textContent = ms.toFixed(0); out.dataset.ms = ms.toFixed(1); }
    });
  }
  return {
    requestPre: function (payload) {
      if (isMapUpdate(payload)) { attach(); started = performance.now(); }
    },
    requestPost: function (payload, response) {
      // A rejected value leaves the map as it was: nothing will be drawn, so stop waiting.
      if (isMapUpdate(payload) && !(response && response.map)) { started = null; }
    }
  };
})();
