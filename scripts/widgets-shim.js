// Loaded after require.js and before the ipywidgets html-manager
// (see nb_ipywidgets_js in _config.yml); copied to _build/html/vendor/.
(function () {
  var src = document.currentScript.src;
  var vendor = src.slice(0, src.lastIndexOf("/") + 1);
  // The html-manager's AMD modules look for their font files next to their
  // module path: point @jupyter-widgets/* at the vendored dist/ folder.
  var dist = vendor + "html-manager/dist";
  require.config({ paths: { "@jupyter-widgets/html-manager/dist": dist, "@jupyter-widgets": dist } });
  // It typesets widget labels with the MathJax 2 API: map that onto MathJax 3.
  document.addEventListener("DOMContentLoaded", function () {
    var MJ = window.MathJax;
    if (MJ && !MJ.Hub && MJ.typesetPromise) {
      MJ.Hub = { Queue: function (job) { MJ.typesetPromise([job[2]]); } };
    }
  });
})();
