// Charts for the studio's pages and the piece report, drawn by Chart.js (loaded
// before this script as the global `Chart`). A chart is described as in
// chart/chart.h: a title, x and y axes each titled with its unit, series with
// legend labels, and markers (vertical lines). Tick labels are never rotated;
// Chart.js skips ticks rather than let their labels touch.
(function () {
  'use strict';

  const themes = {
    light: { text: '#222', grid: '#dddddd', background: '#ffffff' },
    dark: { text: '#ccd', grid: '#333a44', background: '#14161a' },
  };

  // "pressure (bar)"; a count reads "samples (count)".
  function axisLabel(axis) {
    return axis.unit ? `${axis.title} (${axis.unit})` : axis.title;
  }

  // Horizontal labels need room for their width; vertical ones only their height,
  // and few enough ticks that none has to be skipped (6 on a short chart).
  function scale(axis, theme, horizontal) {
    return {
      type: 'linear',
      min: axis.min,
      max: axis.max,
      title: { display: true, text: axisLabel(axis), color: theme.text, font: { size: 13 } },
      ticks: horizontal
        ? { color: theme.text, maxRotation: 0, minRotation: 0, autoSkip: true, autoSkipPadding: 14 }
        : { color: theme.text, autoSkip: true, autoSkipPadding: 3, maxTicksLimit: 6 },
      grid: { color: theme.grid },
    };
  }

  function dataset(series) {
    const common = { label: series.label, borderColor: series.colour, backgroundColor: series.colour };
    if (series.style === 'bars') {
      // x holds the n + 1 bin edges: each bar sits on its bin's centre, as wide as the bin.
      const data = series.y.map((y, i) => ({ x: (series.x[i] + series.x[i + 1]) / 2, y }));
      return { ...common, type: 'bar', data, barPercentage: 1, categoryPercentage: 1, borderWidth: 0 };
    }
    const data = series.x.map((x, i) => ({ x, y: series.y[i] }));
    return {
      ...common,
      type: 'line',
      data,
      borderWidth: 2,
      showLine: series.style !== 'points',
      pointRadius: series.style === 'line' ? 0 : 3,
    };
  }

  function markerDataset(marker, yMax) {
    return {
      type: 'line', label: marker.label, borderColor: marker.colour, backgroundColor: marker.colour,
      borderWidth: 2, borderDash: [6, 4], pointRadius: 0,
      order: -1,  // drawn over the series (Chart.js draws lower orders last)
      data: [{ x: marker.x, y: 0 }, { x: marker.x, y: yMax }],
    };
  }

  // Draws `spec` on `canvas`; returns the Chart.
  function anamorphChart(canvas, spec, themeName = 'light') {
    const theme = themes[themeName];
    const datasets = spec.series.map(dataset);
    let yMax = spec.y.max;
    if (yMax === undefined) {
      yMax = 0;
      for (const s of spec.series) for (const y of s.y) yMax = Math.max(yMax, y);
    }
    for (const m of spec.markers || []) datasets.push(markerDataset(m, yMax));
    return new Chart(canvas, {
      type: 'line',
      data: { datasets },
      options: {
        animation: false,
        responsive: true,
        maintainAspectRatio: false,
        parsing: false,
        scales: { x: scale(spec.x, theme, true), y: scale(spec.y, theme, false) },
        plugins: {
          title: { display: true, text: spec.title, color: theme.text, font: { size: 14, weight: 'normal' } },
          legend: { display: true, labels: { color: theme.text, boxHeight: 2 } },
          tooltip: { mode: 'nearest', intersect: false },
        },
      },
    });
  }

  // Replaces a series' points (x[], y[]) and redraws without animation.
  function setSeries(chart, index, x, y) {
    chart.data.datasets[index].data = x.map((v, i) => ({ x: v, y: y[i] }));
    chart.update('none');
  }

  window.anamorphChart = anamorphChart;
  window.anamorphChart.setSeries = setSeries;
  window.anamorphChart.axisLabel = axisLabel;
})();
