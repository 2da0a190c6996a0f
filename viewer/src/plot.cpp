// Line charts through VTK's context (2-D) pipeline, rendered offscreen on the shared X
// connection like the 3-D renders, read back with vtkWindowToImageFilter.
#include <cmath>
#include <stdexcept>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "rad/viewer/plot.h"
#include "render_support.h"
#include "vtk_support.h"

namespace rad::viewer {
namespace {

// Distinct, colour-blind-friendly line colours (Okabe-Ito), cycled.
constexpr unsigned char kColours[][3] = {{0, 114, 178},  {213, 94, 0},   {0, 158, 115},
                                         {204, 121, 167}, {230, 159, 0}, {86, 180, 233},
                                         {0, 0, 0},       {240, 228, 66}};

bool usable(double v, bool log_axis) { return std::isfinite(v) && (!log_axis || v > 0); }

}  // namespace

void write_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options,
                     const std::filesystem::path& path) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw std::runtime_error("plot: image size out of range");
  void* display = detail::x_display();

  vtkNew<vtkContextView> view;
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetSize(options.width, options.height);
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<io::detail::VtkMessages> messages;
  messages->watch(window);
  io::detail::ScopedVtkOutputCapture capture(*messages);

  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(options.title);
  chart->GetTitleProperties()->SetFontSize(16);
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  vtkAxis* x_axis = chart->GetAxis(vtkAxis::BOTTOM);
  vtkAxis* y_axis = chart->GetAxis(vtkAxis::LEFT);
  x_axis->SetTitle(options.x_label);
  y_axis->SetTitle(options.y_label);

  // One table per series: the curves have different x values.
  std::vector<vtkSmartPointer<vtkTable>> tables;
  int drawn = 0;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& ps = series[s];
    vtkNew<vtkDoubleArray> xs, ys;
    xs->SetName(options.x_label.empty() ? "x" : options.x_label.c_str());
    ys->SetName(ps.name.empty() ? ("series " + std::to_string(s)).c_str() : ps.name.c_str());
    for (std::size_t i = 0; i < ps.x.size() && i < ps.y.size(); ++i) {
      if (!usable(ps.x[i], options.log_x) || !usable(ps.y[i], options.log_y)) continue;
      xs->InsertNextValue(ps.x[i]);
      ys->InsertNextValue(ps.y[i]);
    }
    if (xs->GetNumberOfTuples() == 0) continue;
    auto table = vtkSmartPointer<vtkTable>::New();
    table->AddColumn(xs);
    table->AddColumn(ys);
    tables.push_back(table);
    // A single point cannot be a line (VTK reports an error for it): draw it as a marker.
    vtkPlot* line = chart->AddPlot(xs->GetNumberOfTuples() > 1 ? vtkChart::LINE : vtkChart::POINTS);
    line->SetInputData(table, 0, 1);
    const auto& c = kColours[drawn % (sizeof kColours / sizeof kColours[0])];
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth(2.0);
    if (auto* points = vtkPlotPoints::SafeDownCast(line)) points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    ++drawn;
  }
  // Log axes after the data: vtkAxis refuses log scale while its range includes <= 0.
  if (drawn > 0) {
    x_axis->SetLogScale(options.log_x);
    y_axis->SetLogScale(options.log_y);
  }

  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* image = grab->GetOutput();
  int dims[3] = {0, 0, 0};
  image->GetDimensions(dims);
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  if (messages->has_errors() || scalars == nullptr || dims[0] < 1 || dims[1] < 1 ||
      scalars->GetNumberOfComponents() < 3) {
    throw std::runtime_error("plot: VTK could not render the chart: " + messages->first_error());
  }
  const int w = dims[0], h = dims[1], nc = scalars->GetNumberOfComponents();
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  const unsigned char* src = scalars->GetPointer(0);
  for (int y = 0; y < h; ++y) {
    // vtkImageData rows run bottom-up; PNG rows top-down.
    const unsigned char* row = src + static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w) * nc;
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(static_cast<std::size_t>(y) * w + x) * 3 + c] = row[static_cast<std::size_t>(x) * nc + c];
  }
  io::write_png8(rgb, w, h, path);
}

}  // namespace rad::viewer
