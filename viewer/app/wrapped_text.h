// Read-only text that is always shown whole: wrapped at word boundaries, or anywhere inside a
// word too long for the width (a long name in a warning), and as tall as its lines. A QLabel
// with word wrap leaves long names running off its side, and a dock sizes it to one line.
#pragma once

#include <QTextEdit>

namespace cryptomatte::viewer {

class WrappedText : public QTextEdit {
    Q_OBJECT

public:
    explicit WrappedText(QWidget* parent = nullptr);

    void setText(const QString& text);
    QString text() const { return toPlainText(); }
    // The height the text needs at the current width.
    int text_height() const;

protected:
    void resizeEvent(QResizeEvent* event) override;

private:
    void fit_height();
};

}  // namespace cryptomatte::viewer
